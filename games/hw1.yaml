# hw1: the Low Poly Guy playing keyframed clips, skinned on the GPU.
# SPACE cycles skin / bones / transparent skin with bones; 1, 2, 3 switch clips (idle,
# walk, wave) with a cross-fade; P pauses; + and - change the playback speed; K switches
# between linear blend and dual-quaternion skinning.
name: hw1
plugins: [hw1]
settings:
  title: "engine: hw1 - skeletal animation"
entities:
  - name: camera
    camera: {target: [0, 0.95, 0], distance: 3.6, yaw: 0.55, pitch: 0.18}
  - name: guy
    transform: {position: [0, 0, 0]}
    character: {model: assets/lowpoly_guy.glb, clip: walk, fade: 0.3}
