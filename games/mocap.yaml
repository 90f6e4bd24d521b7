# Motion capture: the guy performing a walk retargeted at load from a BVH capture (a
# CMU-style skeleton in a T-pose, units of 0.056444 m), beside that capture drawn as bones.
name: mocap
settings:
  title: "engine: mocap retargeted onto the Low Poly Guy"
entities:
  - name: camera
    camera: {target: [0.0, 0.85, 0.9], distance: 4.4, yaw: 0.75, pitch: 0.2}
  - name: guy
    transform: {position: [-0.5, 0.0, 0.0]}
    character:
      model: assets/lowpoly_guy.glb
      clips: {mocap_walk: {from: assets/mocap/synthetic_walk.bvh}}   # map: MAP.yaml, feet: lock
      clip: mocap_walk
  - name: capture
    transform: {position: [0.5, 0.0, 0.0], scale: [0.056444, 0.056444, 0.056444]}
    character: {model: assets/mocap/synthetic_walk.bvh, render: bones}
