# A rope bridge: twelve planks hung by rope segments (distance joints) between two posts,
# settled under its own weight, two crates resting on it. SPACE, then drag a plank or a crate.
name: bridge
settings:
  title: "engine: rope bridge"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 2, damping: 0.05, friction: 0.6}
joints:
  - {type: distance, a: plank00, anchor_a: [-0.125, 0, -0.28], b: world, anchor_b: [-1.8900, 1.6, -0.28], length: 0.09}
  - {type: distance, a: plank00, anchor_a: [-0.125, 0, 0.28], b: world, anchor_b: [-1.8900, 1.6, 0.28], length: 0.09}
  - {type: distance, a: plank01, anchor_a: [-0.125, 0, -0.28], b: plank00, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank01, anchor_a: [-0.125, 0, 0.28], b: plank00, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank02, anchor_a: [-0.125, 0, -0.28], b: plank01, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank02, anchor_a: [-0.125, 0, 0.28], b: plank01, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank03, anchor_a: [-0.125, 0, -0.28], b: plank02, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank03, anchor_a: [-0.125, 0, 0.28], b: plank02, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank04, anchor_a: [-0.125, 0, -0.28], b: plank03, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank04, anchor_a: [-0.125, 0, 0.28], b: plank03, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank05, anchor_a: [-0.125, 0, -0.28], b: plank04, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank05, anchor_a: [-0.125, 0, 0.28], b: plank04, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank06, anchor_a: [-0.125, 0, -0.28], b: plank05, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank06, anchor_a: [-0.125, 0, 0.28], b: plank05, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank07, anchor_a: [-0.125, 0, -0.28], b: plank06, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank07, anchor_a: [-0.125, 0, 0.28], b: plank06, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank08, anchor_a: [-0.125, 0, -0.28], b: plank07, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank08, anchor_a: [-0.125, 0, 0.28], b: plank07, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank09, anchor_a: [-0.125, 0, -0.28], b: plank08, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank09, anchor_a: [-0.125, 0, 0.28], b: plank08, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank10, anchor_a: [-0.125, 0, -0.28], b: plank09, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank10, anchor_a: [-0.125, 0, 0.28], b: plank09, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank11, anchor_a: [-0.125, 0, -0.28], b: plank10, anchor_b: [0.125, 0, -0.28], length: 0.09}
  - {type: distance, a: plank11, anchor_a: [-0.125, 0, 0.28], b: plank10, anchor_b: [0.125, 0, 0.28], length: 0.09}
  - {type: distance, a: plank11, anchor_a: [0.125, 0, -0.28], b: world, anchor_b: [1.8900, 1.6, -0.28], length: 0.09}
  - {type: distance, a: plank11, anchor_a: [0.125, 0, 0.28], b: world, anchor_b: [1.8900, 1.6, 0.28], length: 0.09}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0], distance: 5.0, yaw: 0.45, pitch: 0.3}
  - name: postL
    transform: {position: [-1.940, 0.850, 0]}
    shape: {kind: box, size: [0.1, 1.70, 0.70]}
    material: {color: [0.35, 0.3, 0.25]}
  - name: postR
    transform: {position: [1.940, 0.850, 0]}
    shape: {kind: box, size: [0.1, 1.70, 0.70]}
    material: {color: [0.35, 0.3, 0.25]}
  - name: plank00
    transform: {position: [-1.721846, 1.466101, -0.000000], rotation: [0.00000003, -0.00000001, -0.32153689, 0.94689705]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank01
    transform: {position: [-1.443035, 1.271995, -0.000000], rotation: [0.00000005, -0.00000002, -0.27674562, 0.96094322]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank02
    transform: {position: [-1.146284, 1.106772, -0.000000], rotation: [0.00000004, -0.00000002, -0.22525575, 0.97429967]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank03
    transform: {position: [-0.832932, 0.975963, -0.000000], rotation: [0.00000003, -0.00000002, -0.16707497, 0.98594419]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank04
    transform: {position: [-0.505877, 0.884969, -0.000000], rotation: [0.00000004, -0.00000002, -0.10300660, 0.99468067]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank05
    transform: {position: [-0.169697, 0.838211, -0.000000], rotation: [0.00000001, -0.00000002, -0.03482981, 0.99939326]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank06
    transform: {position: [0.169697, 0.838211, 0.000000], rotation: [0.00000001, -0.00000002, 0.03482980, 0.99939326]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank07
    transform: {position: [0.505877, 0.884969, 0.000000], rotation: [-0.00000001, -0.00000002, 0.10300661, 0.99468067]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank08
    transform: {position: [0.832932, 0.975963, 0.000000], rotation: [-0.00000002, -0.00000002, 0.16707498, 0.98594419]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank09
    transform: {position: [1.146284, 1.106772, 0.000000], rotation: [-0.00000006, -0.00000003, 0.22525571, 0.97429968]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank10
    transform: {position: [1.443035, 1.271995, 0.000000], rotation: [-0.00000007, -0.00000003, 0.27674561, 0.96094322]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.55, 0.4, 0.25]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: plank11
    transform: {position: [1.721846, 1.466101, 0.000000], rotation: [-0.00000004, -0.00000002, 0.32153689, 0.94689705]}
    shape: {kind: box, size: [0.25, 0.04, 0.6]}
    material: {color: [0.62, 0.45, 0.28]}
    rigid_body: {mass: 1.0}
    pickable: {mode: spring}
  - name: crate_a
    transform: {position: [-0.5059, 1.0650, 0.0]}
    shape: {kind: box, size: [0.3, 0.3, 0.3]}
    material: {color: [0.8, 0.55, 0.3]}
    rigid_body: {mass: 2.0}
    pickable: {mode: spring}
  - name: crate_b
    transform: {position: [0.8329, 1.1310, 0.0]}
    shape: {kind: box, size: [0.25, 0.25, 0.25]}
    material: {color: [0.7, 0.45, 0.25]}
    rigid_body: {mass: 1.5}
    pickable: {mode: spring}
