"""The data contract: telemetry records, stamp checks, PS-set model interpolation and the synchroniser."""
