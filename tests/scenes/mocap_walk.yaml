# games/mocap.yaml: the retargeted walk keeps the guy's toes on or above the floor (the
# toe joint's rest height is 0.02 m) and carries him forwards as the capture goes.
scene: games/mocap.yaml
frames: 119
expect:
  - {at: all, value: entities.guy.joints.Bone17.13, min: 0.0199}
  - {at: all, value: entities.guy.joints.Bone21.13, min: 0.0199}
  - {at: last, value: entities.guy.joints.Dummy01.14, min: 1.9}
  - {at: all, value: entities.capture.joints.Hips.13, min: 0.85, max: 0.99}
