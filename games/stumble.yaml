# stumble: the Low Poly Guy walks powered (his capsules are dynamic bodies, joint motors
# drive them toward the walk clip, a bounded spring holds his pelvis). A shove in the
# back at 2 s staggers him; a blow to the chest at 6 s floors him; he lies still, gets
# up and walks on. A middle click (or CTRL and a left click) on a body part pushes it;
# R makes him limp.
name: stumble
plugins: [ragdoll]
settings:
  title: "engine: stumble"
physics: {integrator: rattle, substeps: 4, friction: 0.8, tolerance: 1.0e-8}
entities:
  - name: camera
    camera: {target: [0, 0.8, 5.5], distance: 8.0, yaw: 1.57, pitch: 0.15}
  - name: guy
    transform: {position: [0, 0, 0]}
    character: {model: assets/lowpoly_guy.glb, clip: walk, fade: 0.3}
    ragdoll:
      mode: powered
      mass: 70.0
      walk: true
      hits:
        - {t: 2.0, bone: Bone03, impulse: [50.0, 0.0, 0.0]}     # a shove (under limp_impulse, 80 N s): he staggers
        - {t: 6.0, bone: Bone03, impulse: [0.0, 10.0, -95.0]}   # a blow to the chest: he falls
