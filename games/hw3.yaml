# hw3: CCD inverse kinematics. SPACE toggles pick mode (the camera freezes); drag the
# yellow target with the left mouse button (hold SHIFT to move it along the floor).
# Within reach, the guy's chain Bone01 -> Bone09 reaches it; out of reach he walks to it.
# Place the target before the run: --set entities.target.transform.position=[1.5,1.2,2.0]
name: hw3
plugins: [hw3]
settings:
  title: "engine: hw3 - inverse kinematics"
picking: {key: SPACE}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0.3], distance: 4.2, yaw: 0.5, pitch: 0.2}
  - name: guy
    transform: {position: [0, 0, 0]}
    character: {model: assets/lowpoly_guy.glb, clip: idle}
    foot_lock: {}
    steering: {max_speed: 1.3, max_accel: 1.2, max_turn_rate: 2.0, slow_radius: 1.5, stand_off: 0.45}
    reach:
      target: target
      chain: [Bone01, Bone02, Bone03, Bone06, Bone07, Bone08, Bone09]
      priority: [Bone08, Bone07, Bone06, Bone01, Bone02, Bone03, Bone09]
      limits: {Bone01: 0.1, Bone02: 0.1, Bone03: 0.1, Bone06: 0.2, Bone07: 0.3, Bone08: 0.6, Bone09: 0.1}
      damping: 0.5
      iterations: 8
      solver: ccd
      blend_time: 0.4
  - name: target
    transform: {position: [-0.45, 1.15, 0.35]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.95, 0.8, 0.1]}
    pickable: {}
