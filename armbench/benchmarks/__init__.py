"""Benchmarks: episodes, suites (TOML), the parallel runner, metrics and the report."""

from armbench.benchmarks.episode import EpisodeResult, RunConfig, run_episode

__all__ = ["EpisodeResult", "RunConfig", "run_episode"]
