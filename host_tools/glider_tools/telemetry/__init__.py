"""Telemetry: LCM logs (record, read, CSV, summary), plots, a MAVLink stream, CAN log decoding."""
