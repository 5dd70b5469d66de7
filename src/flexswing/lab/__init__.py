"""The lab: measured swings and their files, identification of a club from a measured swing, the virtual robot."""
