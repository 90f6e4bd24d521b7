# K switches linear blend and dual-quaternion skinning live, for every character.
scene: games/twist.yaml
replay: tests/replays/twist_keys.yaml
frames: 60
expect:
  - {at: 5, value: entities.linear.skinning, equals: linear}
  - {at: 5, value: entities.dqs.skinning, equals: dqs}
  - {at: [11, 39], value: entities.linear.skinning, equals: dqs}
  - {at: [11, 39], value: entities.dqs.skinning, equals: linear}
  - {at: last, value: entities.linear.skinning, equals: linear}
  # the twist clip plays: 1 s in, the forearm has turned pi (1 - cos(pi / 2)) / 2 = pi / 2
  # about +Y, so its world matrix's first entry, cos(pi / 2), is 0 (0.5 s in: cos(0.4601))
  - {at: 60, value: entities.dqs.clip_time, approx: 1.0, tol: 1.0e-9}
  - {at: 60, value: entities.dqs.joints.Forearm.0, approx: 0.0, tol: 1.0e-6}
  - {at: 30, value: entities.dqs.joints.Forearm.0, approx: 0.8960189359268066, tol: 1.0e-6}
