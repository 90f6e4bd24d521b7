# hw4: constrained rigid bodies. SPACE toggles pick mode; drag a body with the left mouse
# button and a spring pulls it; released, it swings and settles.
# On the beam: a pendulum on a rod and a 10-link chain. In front: a Newton's cradle, a
# stack of four boxes, and crates and a ball on the floor (friction 0.5). More in
# games/: double_pendulum, chain, cradle, stack, door (a hinge with limits), boxes.
name: hw4
plugins: [hw4]
settings:
  title: "engine: hw4 - constrained dynamics"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 1, damping: 0.02, friction: 0.5, tolerance: 1.0e-8}  # joints to 10 nm
chain: {links: 10, link_length: 0.15, mass: 0.1, radius: 0.04, release_angle: 35.0, anchor: [0.3, 2.2, 0.0]}
joints:
  - {type: distance, a: bob, b: world, anchor_b: [-1.2, 2.2, 0.0], length: 1.0}
  - {type: distance, a: ball0, b: world, anchor_b: [0.700, 1.0, 1.000]}
  - {type: distance, a: ball0, b: world, anchor_b: [0.700, 1.0, 1.400]}
  - {type: distance, a: ball1, b: world, anchor_b: [0.800, 1.0, 1.000]}
  - {type: distance, a: ball1, b: world, anchor_b: [0.800, 1.0, 1.400]}
  - {type: distance, a: ball2, b: world, anchor_b: [0.900, 1.0, 1.000]}
  - {type: distance, a: ball2, b: world, anchor_b: [0.900, 1.0, 1.400]}
  - {type: distance, a: ball3, b: world, anchor_b: [1.000, 1.0, 1.000]}
  - {type: distance, a: ball3, b: world, anchor_b: [1.000, 1.0, 1.400]}
  - {type: distance, a: ball4, b: world, anchor_b: [1.100, 1.0, 1.000]}
  - {type: distance, a: ball4, b: world, anchor_b: [1.100, 1.0, 1.400]}
entities:
  - name: camera
    camera: {target: [0, 1.2, 0.4], distance: 5.2, yaw: 0.0, pitch: 0.2}
  - name: beam
    transform: {position: [0.0, 2.22, 0.0]}
    shape: {kind: box, size: [3.0, 0.04, 0.1]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: bob
    transform: {position: [-0.7, 1.3339745962155614, 0.0]}  # 30 degrees on the 1 m rod
    shape: {kind: sphere, radius: 0.1}
    material: {color: [0.85, 0.3, 0.2]}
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
    transform: {position: [1.6, 0.15, 0.5]}
    shape: {kind: sphere, radius: 0.15}
    material: {color: [0.9, 0.85, 0.3]}
    rigid_body: {mass: 0.5}
    pickable: {mode: spring}
  - name: cradle_bar
    transform: {position: [0.9, 1.01, 1.2]}
    shape: {kind: box, size: [0.65, 0.02, 0.48]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: ball0
    transform: {position: [0.384533, 0.549466, 1.2]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball1
    transform: {position: [0.800000, 0.450000, 1.2]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball2
    transform: {position: [0.900000, 0.450000, 1.2]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball3
    transform: {position: [1.000000, 0.450000, 1.2]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball4
    transform: {position: [1.100000, 0.450000, 1.2]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: block0
    transform: {position: [-1.4, 0.1, 1.2]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: block1
    transform: {position: [-1.4, 0.3, 1.2]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: block2
    transform: {position: [-1.4, 0.5, 1.2]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: block3
    transform: {position: [-1.4, 0.7, 1.2]}
    shape: {kind: box, size: [0.2, 0.2, 0.2]}
    material: {color: [0.9, 0.6, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
