"""Studies of a robot that are not episodes: wrench capability, torque statistics."""
