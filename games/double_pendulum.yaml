# Two uniform 1 kg, 1 m rods on ball joints (the first on a fixed pivot), released
# horizontal at rest: the compound double pendulum, a chaotic classic.
name: double_pendulum
settings:
  title: "engine: double pendulum"
physics: {integrator: rattle, substeps: 8, floor: false}
joints:
  - {type: ball, a: rod1, anchor_a: [0.0, 0.5, 0.0], b: world, anchor_b: [0.0, 3.0, 0.0]}
  - {type: ball, a: rod2, anchor_a: [0.0, 0.5, 0.0], b: rod1, anchor_b: [0.0, -0.5, 0.0]}
entities:
  - name: camera
    camera: {target: [0, 2.0, 0], distance: 6.0, yaw: 0.0, pitch: 0.05}
  - name: rod1
    # along its local +Y, turned to point from the pivot to +X
    transform: {position: [0.5, 3.0, 0.0], rotation: [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]}
    shape: {kind: capsule, radius: 0.03, height: 0.94}
    material: {color: [0.25, 0.55, 0.85]}
    rigid_body: {mass: 1.0, inertia: [0.0833333333333333, 1.0e-6, 0.0833333333333333]}
  - name: rod2
    transform: {position: [1.5, 3.0, 0.0], rotation: [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]}
    shape: {kind: capsule, radius: 0.03, height: 0.94}
    material: {color: [0.35, 0.75, 0.4]}
    rigid_body: {mass: 1.0, inertia: [0.0833333333333333, 1.0e-6, 0.0833333333333333]}
