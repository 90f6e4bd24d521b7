# Motion capture: the guy performing a walk retargeted at load from a BVH capture (a
# CMU-style skeleton in a T-pose, units of 0.056444 m), beside that capture drawn as bones.
name: mocap
settings:
  title: "engine: mocap retargeted onto the Low Poly Guy"
entities:
  - name: camera
    camera: {target: [0.0, 0.8, 0.9], distance: 4.4, yaw: -1.2, pitch: 0.12}
  - name: guy
    transform: {position: [0.0, 0.0, 0.6]}
    character:
      model: assets/lowpoly_guy.glb
      clips: {mocap_walk: {from: assets/mocap/synthetic_walk.bvh}}   # map: MAP.yaml, feet: lock
      clip: mocap_walk
  - name: capture
    transform: {position: [0.0, 0.0, -0.6], scale: [0.056444, 0.056444, 0.056444]}
    character: {model: assets/mocap/synthetic_walk.bvh, render: bones}
