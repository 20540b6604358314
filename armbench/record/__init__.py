"""armbench.record."""
