# Linear blend beside dual-quaternion skinning: two striped arms whose forearm joint turns
# about the arm's axis from 0 to 180 degrees and back every 4 s. Left: linear blend, whose
# middle pinches to a point at 180 degrees (the candy wrapper); right: dual quaternions,
# which keep the radius. K swaps the two methods (hw1's keys all work).
name: twist
plugins: [hw1]
settings:
  title: "engine: linear blend (left) and dual-quaternion skinning (right)"
entities:
  - name: camera
    camera: {target: [0, 0.8, 0], distance: 2.6, yaw: 0.0, pitch: 0.12}
  - name: linear
    transform: {position: [-0.3, 0, 0]}
    character: {model: assets/twist_arm.glb, clip: twist, skinning: linear}
  - name: dqs
    transform: {position: [0.3, 0, 0]}
    character: {model: assets/twist_arm.glb, clip: twist, skinning: dqs}
