"""Statistics of the study: run outputs -> groups -> tests -> the claims table (summary.md)."""
