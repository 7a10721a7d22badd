# The default property of `mil falsify` (schema mil.spec/1, docs/falsify.md): the safety
# criteria every scenario must meet, in STL (rtamt syntax, times in seconds). Each formula
# names the scenario criterion it mirrors; generated scenarios carry those criteria, so a
# falsifying scenario also fails `mil run`. The property's robustness is the smallest of
# the formulas' robustness, each divided by its scale (its threshold; 2 m, the min_gap_m
# default, for the gap) so that a margin in metres and one in seconds compare.
schema: mil.spec/1
name: cutin_safety
description: >-
  No collision, TTC never below the 1.5 s critical threshold, and within 10 s of the lane
  change the time gap is back at ISO 15622's minimum steady-state 0.8 s and stays there.
specs:
  no_collision:
    stl: always (gap > 0)
    criterion: {no_collision: {}}
    scale: 2.0
  min_ttc:
    stl: always (ttc >= 1.5)
    criterion: {min_ttc_s: {threshold: 1.5}}
    scale: 1.5
  time_gap_recovery:
    stl: always ((lane_change >= 0.5) -> (eventually[0:10] (always (thw >= 0.8))))
    criterion: {time_gap_recovery_s: {threshold: 10.0, time_gap_s: 0.8}}
    scale: 0.8
# bounds: {gap_m: [8, 28], ...}   # default: the 5-95 % spread of the extracted events
