"""Tools that read warpevo runs (installed as ``warpevo.tools``): inspect, report, replay, bench."""
