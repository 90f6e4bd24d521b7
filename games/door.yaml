# A door on a hinge with limits: it swings about its vertical hinge, pushed open at the
# start, and stops at -100 and +100 degrees from where it started (the start pose is 0).
# engine run games/door.yaml ; engine plot games/door.yaml out.png
name: door
settings:
  title: "engine: a hinge with limits"
picking: {key: SPACE}
physics: {integrator: rattle, substeps: 4, damping: 0.05}
joints:
  - {type: hinge, a: door, anchor_a: [-0.4, 0, 0], b: world, anchor_b: [0.0, 1.05, 0.0],
     axis_a: [0, 1, 0], axis_b: [0, 1, 0], limits: [-100, 100]}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0], distance: 3.5, yaw: 0.5, pitch: 0.35}
  - name: post
    transform: {position: [0.0, 1.0, 0.0]}
    shape: {kind: box, size: [0.06, 2.0, 0.06]}
    material: {color: [0.3, 0.3, 0.35]}
  - name: door
    transform: {position: [0.4, 1.05, 0.0]}
    shape: {kind: box, size: [0.8, 1.9, 0.04]}
    material: {color: [0.55, 0.4, 0.3]}
    rigid_body: {mass: 10.0, angular_velocity: [0.0, 3.0, 0.0]}
    pickable: {mode: spring}
