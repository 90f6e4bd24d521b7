# hw1 controls through a recorded replay: render modes, clip switches with cross-fade,
# pause, playback speed; and the walk keeps both ankles above the floor.
scene: games/hw1.yaml
replay: tests/replays/hw1_keys.yaml
expect:
  - {at: 5, value: entities.guy.render, equals: skin}
  - {at: 15, value: entities.guy.render, equals: bones}
  - {at: 25, value: entities.guy.render, equals: skin+bones}
  - {at: 29, value: entities.guy.clip, equals: walk}
  - {at: 40, value: entities.guy.clip, equals: idle}
  - {at: 70, value: entities.guy.clip, equals: wave}
  # paused from frame 90 to 100: the clip clock stands still
  - {at: [92, 100], value: entities.guy.paused, equals: true}
  - {at: 100, value: entities.guy.clip_time, approx: 0.5, tol: 1.0e-9}
  - {at: 92, value: entities.guy.clip_time, approx: 0.5, tol: 1.0e-9}
  - {at: last, value: entities.guy.speed, approx: 1.25, tol: 1.0e-12}
  # the walk (frames 1-30): ankles stay at or above their 8 cm rest height
  - {at: [1, 30], value: entities.guy.joints.Bone16.13, min: 0.079}
  - {at: [1, 30], value: entities.guy.joints.Bone20.13, min: 0.079}
  # the wave raises the right hand above the head
  - {at: 100, value: entities.guy.joints.Bone09.13, min: 1.8}
