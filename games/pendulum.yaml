# A 1 kg bob on a 1 m rod (a distance constraint from a fixed pivot to the bob's centre),
# released at rest 30 degrees from the vertical, no damping.
# engine run games/pendulum.yaml --set physics.integrator=damped_euler --set physics.damping=0.05
name: pendulum
settings:
  title: "engine: pendulum"
physics: {integrator: rattle, substeps: 4, damping: 0.0, floor: false}
joints:
  - {type: distance, a: bob, b: world, anchor_b: [0.0, 2.0, 0.0], length: 1.0}
entities:
  - name: camera
    camera: {target: [0, 1.5, 0], distance: 3.5, yaw: 0.0, pitch: 0.1}
  - name: pivot
    transform: {position: [0.0, 2.0, 0.0]}
    shape: {kind: sphere, radius: 0.03}
    material: {color: [0.2, 0.2, 0.2]}
  - name: bob
    # 30 degrees: (sin 30, 2 - cos 30) metres
    transform: {position: [0.5, 1.1339745962155614, 0.0]}
    shape: {kind: sphere, radius: 0.08}
    material: {color: [0.85, 0.3, 0.2]}
    rigid_body: {mass: 1.0}
