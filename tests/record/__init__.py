"""Tests of armbench.record: the MCAP recorder, its encoders and the log reader."""
