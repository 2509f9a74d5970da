# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Heading-law stand-off (README 'Guidance laws'): ILOS on a 60 L leg north across the current
# (east), then 20 L east; Delta = 2 L.
name: repro_sdv_beam_ilos
description: "SDV with ILOS on a 60 L leg north across an east current, then 20 L east."
frame: map
acceptance_radius: 3.0
depth_acceptance: 0.5
lookahead: 10.6070        # m, Delta = 2 L
switching: acceptance
end_action: hold
guidance:
  law: ilos
  integral_gain: 0.5
waypoints:
  - {x: 0.0000, y: 318.2112, depth: 10, speed: 1.8288}   # 60 L north
  - {x: 106.0704, y: 318.2112, depth: 10, speed: 1.8288}   # 20 L east
