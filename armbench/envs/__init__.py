"""armbench.envs."""
