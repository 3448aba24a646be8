"""The commands that read warpevo runs: warpevo-inspect, -report, -replay, -carry and -export."""
