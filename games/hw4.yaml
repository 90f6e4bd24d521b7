# hw4 (so far): constrained rigid bodies. SPACE toggles pick mode; drag a body with the
# left mouse button and a spring pulls it; released, it swings and settles.
# A pendulum on a rod, a double pendulum of two rods on ball joints, a 15-link chain, and
# boxes and a ball resting on the floor (friction 0.5).
name: hw4
plugins: [hw4]
settings:
  title: "engine: hw4 - constrained dynamics"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 2, damping: 0.02, friction: 0.5}
chain: {links: 15, link_length: 0.1, mass: 0.1, radius: 0.015, release_angle: 60.0, anchor: [1.2, 2.2, 0.0]}
joints:
  - {type: distance, a: bob, b: world, anchor_b: [-1.2, 2.2, 0.0], length: 1.0}
  - {type: ball, a: rod1, anchor_a: [0.0, 0.25, 0.0], b: world, anchor_b: [0.0, 2.2, 0.0]}
  - {type: ball, a: rod2, anchor_a: [0.0, 0.25, 0.0], b: rod1, anchor_b: [0.0, -0.25, 0.0]}
entities:
  - name: camera
    camera: {target: [0, 1.5, 0], distance: 5.0, yaw: 0.0, pitch: 0.1}
  - name: beam
    transform: {position: [0.0, 2.22, 0.0]}
    shape: {kind: box, size: [3.0, 0.04, 0.1]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: bob
    transform: {position: [-0.7, 1.334, 0.0]}
    shape: {kind: sphere, radius: 0.1}
    material: {color: [0.85, 0.3, 0.2]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: rod1
    # hanging from (0, 2.2, 0), turned 90 degrees about z: horizontal, released at rest
    transform: {position: [0.25, 2.2, 0.0], rotation: [0.0, 0.0, 0.7071068, 0.7071068]}
    shape: {kind: capsule, radius: 0.03, height: 0.44}
    material: {color: [0.25, 0.55, 0.85]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: rod2
    transform: {position: [0.75, 2.2, 0.0], rotation: [0.0, 0.0, 0.7071068, 0.7071068]}
    shape: {kind: capsule, radius: 0.03, height: 0.44}
    material: {color: [0.35, 0.75, 0.4]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: crate
    transform: {position: [-0.6, 0.2, 0.8]}
    shape: {kind: box, size: [0.4, 0.4, 0.4]}
    material: {color: [0.8, 0.55, 0.3]}
    rigid_body: {mass: 2.0}
    pickable: {mode: spring}
  - name: crate2
    transform: {position: [-0.05, 0.15, 1.0], rotation: [0.0, 0.2588190, 0.0, 0.9659258]}
    shape: {kind: box, size: [0.3, 0.3, 0.3]}
    material: {color: [0.7, 0.45, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: ball
    transform: {position: [0.6, 0.15, 0.8]}
    shape: {kind: sphere, radius: 0.15}
    material: {color: [0.9, 0.85, 0.3]}
    rigid_body: {mass: 0.5}
    pickable: {mode: spring}
