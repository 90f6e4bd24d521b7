# Torque-free rotation: a 0.1 x 0.2 x 0.4 m box of 2 kg spun about its intermediate axis
# flips over and back (the intermediate-axis theorem), and a symmetric top (two equal
# moments) precesses about its angular momentum. No gravity, no floor, no contacts.
name: tumble
settings:
  title: "engine: torque-free rotation"
physics: {integrator: rattle, substeps: 1, gravity: [0, 0, 0], floor: false, collisions: false, sleep: false}
entities:
  - name: camera
    camera: {target: [0, 1.0, 0], distance: 1.8, yaw: 0.3, pitch: 0.25}
  - name: box
    transform: {position: [-0.35, 1.0, 0.0]}
    shape: {kind: box, size: [0.1, 0.2, 0.4]}
    material: {color: [0.85, 0.35, 0.25]}
    rigid_body: {mass: 2.0, angular_velocity: [0.01, 6.0, 0.01]}
  - name: top
    transform: {position: [0.35, 1.0, 0.0]}
    shape: {kind: box, size: [0.2, 0.4, 0.2]}
    material: {color: [0.25, 0.55, 0.85]}
    rigid_body: {mass: 1.0, angular_velocity: [1.0, 5.0, 0.0]}
