"""The shoulder torque for a club: calibration and plans (planner), plans corrected from trial swings (adapt)."""
