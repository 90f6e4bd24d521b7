# A Newton's cradle: five 0.2 kg balls on V-shaped strings (two distance joints each),
# touching; the first is pulled back 40 degrees and let go. Restitution 0.995.
name: cradle
settings:
  title: "engine: Newton's cradle"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 8, friction: 0.0, floor: false}
joints:
  - {type: distance, a: ball0, b: world, anchor_b: [-0.200, 2.0, -0.3]}
  - {type: distance, a: ball0, b: world, anchor_b: [-0.200, 2.0, 0.3]}
  - {type: distance, a: ball1, b: world, anchor_b: [-0.100, 2.0, -0.3]}
  - {type: distance, a: ball1, b: world, anchor_b: [-0.100, 2.0, 0.3]}
  - {type: distance, a: ball2, b: world, anchor_b: [0.000, 2.0, -0.3]}
  - {type: distance, a: ball2, b: world, anchor_b: [0.000, 2.0, 0.3]}
  - {type: distance, a: ball3, b: world, anchor_b: [0.100, 2.0, -0.3]}
  - {type: distance, a: ball3, b: world, anchor_b: [0.100, 2.0, 0.3]}
  - {type: distance, a: ball4, b: world, anchor_b: [0.200, 2.0, -0.3]}
  - {type: distance, a: ball4, b: world, anchor_b: [0.200, 2.0, 0.3]}
entities:
  - name: camera
    camera: {target: [0, 1.3, 0], distance: 2.6, yaw: 0.35, pitch: 0.2}
  - name: bar
    transform: {position: [0, 2.01, 0]}
    shape: {kind: box, size: [0.70, 0.02, 0.70]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: ball0
    transform: {position: [-0.842788, 1.233956, 0.0]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball1
    transform: {position: [-0.100000, 1.000000, 0.0]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball2
    transform: {position: [0.000000, 1.000000, 0.0]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball3
    transform: {position: [0.100000, 1.000000, 0.0]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
  - name: ball4
    transform: {position: [0.200000, 1.000000, 0.0]}
    shape: {kind: sphere, radius: 0.05}
    material: {color: [0.75, 0.75, 0.8]}
    rigid_body: {mass: 0.2, restitution: 0.995}
    pickable: {mode: spring}
