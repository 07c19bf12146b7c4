"""Serve the ella.sim.v1.Simulator protocol from inside a Virtual Community (ViCo) process.

`mapping` converts ViCo's observation and action dictionaries to and from the protocol's
messages; `server` runs the gRPC service around a ViCo environment object. The same agent
clients then run against ella-sim here and against ViCo wherever ViCo runs.
"""
