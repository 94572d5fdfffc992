# An illustrative commuter line (made up for the tutorial, not a surveyed line): the study
# coach on a network of track sections, from tangent track to an R300 curve. Each section is
# simulated once per wear step and its wear weighted by the network length it stands for
# (docs/methods.md §10, the simulation matrix of the method); left- and right-hand curves
# wear the same wheel groups, so each curve class is given once.
#
# Speeds: the cant deficiency I = 11.8 V^2 / R - D (mm, V in km/h, R in m, 1500 mm between
# the rail centres) stays at or below 76 mm on every curve, well inside the cant deficiency
# limits of EN 13803 for a conventional coach. Friction: dry tangent track, wetter and
# partly contaminated curves (illustrative values).
#
# | section | R (m) | D (mm) | V (km/h) | I (mm) | mu | network (km) |
# |---|---|---|---|---|---|---|
# | 0 tangent | - | 0 | 140 | - | 0.45 | 60 |
# | 1 | 3000 | 40 | 140 | 37 | 0.40 | 10 |
# | 2 | 1500 | 80 | 140 | 74 | 0.40 | 8 |
# | 3 | 1000 | 100 | 120 | 70 | 0.35 | 6 |
# | 4 | 600 | 130 | 100 | 67 | 0.35 | 4 |
# | 5 | 400 | 150 | 85 | 63 | 0.30 | 2 |
# | 6 | 300 | 150 | 75 | 71 | 0.30 | 1 |
#
# The run goes to 200 000 km or to the first EN 15313 reprofiling limit (run.until), with
# robust wear steps of about 0.1 mm (docs/methods.md §10), at most 2000 km long, and the
# vehicle running both ways.
#
# Contact: non-Hertzian patches by elastic strips (docs/methods.md §19). Over a long run the
# profiles wear conformal, where Hertz's rigid contact point jumps and its wear gathers in
# narrow bands (docs/limits.md); the elastic strips match CONTACT's patches on the tread and
# the flange.
extends: study.yaml
name: network
contact:
  normal: elastic_strips
track:
  - {length: 200.0, lead_in: 0.0, transition_in: 0.0, transition_out: 0.0, lead_out: 0.0,
     speed: 140.0, friction: 0.45, network_length: 60000.0}
  - {radius: 3000.0, cant: 0.040, length: 230.0, speed: 140.0, friction: 0.40,
     network_length: 10000.0}
  - {radius: 1500.0, cant: 0.080, length: 250.0, speed: 140.0, friction: 0.40,
     network_length: 8000.0}
  - {radius: 1000.0, cant: 0.100, length: 250.0, speed: 120.0, friction: 0.35,
     network_length: 6000.0}
  - {radius: 600.0, cant: 0.130, length: 280.0, transition_in: 60.0, transition_out: 60.0,
     speed: 100.0, friction: 0.35, network_length: 4000.0}
  - {radius: 400.0, cant: 0.150, length: 300.0, transition_in: 70.0, transition_out: 70.0,
     speed: 85.0, friction: 0.30, network_length: 2000.0}
  - {radius: 300.0, cant: 0.150, length: 300.0, transition_in: 70.0, transition_out: 70.0,
     speed: 75.0, friction: 0.30, network_length: 1000.0}
run:
  steps: 10000     # the most; the run stops at 200 000 km or at a reprofiling limit first
  step_length: robust
  max_depth: 1.0e-4
  max_change: 1.0e-4
  step_min: 1000.0
  step_max: 2000000.0
  directions: both
  keep_history: none
  until:
    distance: 2.0e+8
