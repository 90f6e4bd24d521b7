# The robot (assets/RobotExpressive.glb) driven by an animation graph: a blend space of
# Idle, Walking and Running on the `speed` parameter (m/s, the clips' ground speeds), its
# clips stepping together (phase synced by their foot contacts), walking a circle of 4 m
# at that speed. Speed ramps from idle (1 s) to running (6 s), holds to 7 s and comes back
# to 0 by 11 s; a Wave layer drives the right arm from 3 to 5 s; a Yes nod is added from
# 8 to 9.7 s; the Surprised morph follows the speed. UP / DOWN change the speed by 1 m/s.
name: locomotion
settings:
  title: "engine: locomotion - an animation graph"
entities:
  - name: camera
    camera: {target: [0, 1.5, 0], distance: 14.0, yaw: 0.4, pitch: 0.35}
  - name: robot
    transform: {position: [4, 0, 0]}
    character: {model: assets/RobotExpressive.glb, clip: Idle}
    circle_walk: {radius: 4.0}     # at the blend's ground speed: planted feet stay put
    graph:
      parameters: {speed: 0.0, wave: 0.0, nod: 0.0}
      states:
        move:
          blend: speed
          clips: {Idle: 0.0, Walking: 3.4, Running: 8.5}
        jump: {clip: Jump, loop: false}
      start: move
      transitions:
        - {from: move, to: jump, when: "speed < -0.5", fade: 0.2}
        - {from: jump, to: move, exit_time: 0.9, fade: 0.3}
      layers:
        wave: {clip: Wave, mask: [ShoulderR], mode: override, weight: wave}
        nod: {clip: "Yes", mode: additive, weight: nod}   # quoted: YAML reads a bare Yes as true
      morphs: {Surprised: speed / 8.5}
      curves:
        speed: [[0, 0], [1, 0], [6, 8.5], [7, 8.5], [11, 0], [12, 0]]
        wave: [[0, 0], [2.8, 0], [3.0, 1], [5.0, 1], [5.2, 0]]
        nod: [[0, 0], [7.9, 0], [8.1, 1], [9.5, 1], [9.7, 0]]
      keys:
        UP: {speed: 1.0}
        DOWN: {speed: -1.0}
