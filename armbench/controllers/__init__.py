"""armbench.controllers."""
