# The illustrative commuter line of network.yaml (made up, not a surveyed line) with the
# USFD frictional-work wear function (docs/methods.md §20: the wear rate in three bands of
# Tγ/A, from twin-disc tests of R8T wheel steel on 900A rail) in place of Archard's law
# with Jendel's map, on the same non-Hertzian patches (each patch's Tγ over its own area).
#
# Why a second case: with Jendel's map the narrow patches on the worn flange shoulder fall
# in its seizure region k1 (p > 0.8 H, ten times the wear coefficient of k3), the flange
# wears in bursts, and a single run's mileage to reprofiling is one draw from a wide spread
# (docs/methods.md §10). The USFD function has no such step in pressure; on this network
# its runs scatter far less (benchmarks/README.md, long-distance prediction).
extends: network.yaml
name: network_usfd
wear:
  law: usfd
