"""The onboard ACS: TRIAD with coast gating and AS-set emission (seed 000 sections 2 and 4)."""
