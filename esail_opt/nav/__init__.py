"""Navigation plans: the schedule a spacecraft flies, its files, and its validating replay."""
