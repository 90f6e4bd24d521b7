# three.js's robot (assets/RobotExpressive.glb, CC0) waving with a surprised face: its
# Surprised morph target set by hand in the character's `morphs` field.
name: robot
settings:
  title: "engine: the robot"
entities:
  - name: camera
    camera: {target: [0, 3.0, 0], distance: 8.0, yaw: 0.0, pitch: 0.1}
  - name: robot
    transform: {position: [0, 0, 0]}
    character: {model: assets/RobotExpressive.glb, clip: Wave, morphs: {Surprised: 1.0}}
