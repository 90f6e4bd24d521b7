# A heavy symmetric top on a ball joint: a 0.3 x 0.2 x 0.3 m box of 1 kg, tilted 20
# degrees and spun at 50 rad/s about its axis of symmetry, its bottom face's centre held
# on the top of a post. Gravity makes it precess slowly and nod a little; the energy, the
# vertical angular momentum about the pivot and the spin stay (tests/test_rotation.py).
name: top
settings:
  title: "engine: heavy top"
physics: {integrator: rattle, substeps: 1, floor: false, collisions: false, sleep: false}
joints:
  - {type: ball, a: top, anchor_a: [0, -0.1, 0], b: world, anchor_b: [0, 1, 0]}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0], distance: 1.6, yaw: 0.3, pitch: 0.35}
  - name: post
    transform: {position: [0, 0.5, 0]}
    shape: {kind: box, size: [0.03, 1.0, 0.03]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: top
    transform: {position: [-0.03420201433256687, 1.0939692620785908, 0.0],
                rotation: [0.0, 0.0, 0.17364817766693033, 0.984807753012208]}   # 20 degrees about z
    shape: {kind: box, size: [0.3, 0.2, 0.3]}
    material: {color: [0.85, 0.7, 0.2]}
    rigid_body: {mass: 1.0, angular_velocity: [-17.101007166283436, 46.98463103929542, 0.0]}  # 50 rad/s on its axis
