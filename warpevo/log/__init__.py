"""Run logs: one MCAP file per replication, JSON messages with JSON-schema channels (see schemas)."""
