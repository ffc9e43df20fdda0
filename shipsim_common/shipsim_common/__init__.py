"""Shared node plumbing: parameter specs with ranges, QoS of the contract topics, sim-time stamps, node main."""
