"""Truth simulator: orbit, environment, dynamics, pointing, sensors, telemetry."""
