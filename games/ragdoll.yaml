# ragdoll: the Low Poly Guy walks towards you until a ball hits him in the chest (at
# about 0.53 s), then goes limp from his walking pose, with its joint velocities: he
# falls, and settles on the floor. R makes him limp at once; --set
# entities.guy.ragdoll.limp=true from the start. His capsules (one per bone, fitted to
# the skeleton and the skinned mesh) are kinematic until then: the animation moves them.
name: ragdoll
plugins: [ragdoll]
settings:
  title: "engine: ragdoll"
physics: {integrator: rattle, substeps: 4, friction: 0.8, tolerance: 1.0e-8}
entities:
  - name: camera
    camera: {target: [0, 0.7, 0.8], distance: 4.2, yaw: 1.1, pitch: 0.25}
  - name: guy
    transform: {position: [0, 0, 0]}
    character: {model: assets/lowpoly_guy.glb, clip: walk, fade: 0.3}
    ragdoll: {mass: 70.0, key: R, walk: true}
  - name: ball
    transform: {position: [0.0, 1.3, 5.0]}
    shape: {kind: sphere, radius: 0.15}
    material: {color: [0.9, 0.3, 0.2]}
    rigid_body: {mass: 4.0, linear_velocity: [0.0, 2.75, -8.0], restitution: 0.3}
