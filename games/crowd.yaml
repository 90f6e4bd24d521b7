# crowd: 200 Low Poly Guys wandering a 30 x 30 m floor, posed as one pool and drawn
# instanced (one draw call per primitive). --set crowd.count=1000 for a thousand.
# Each walks to random goals (seek and arrive, separation through a spatial grid),
# its walk synced to its speed, and idles a while at each goal.
name: crowd
plugins: [crowd]
settings:
  title: "engine: crowd"
  grid_size: 40
crowd: {count: 200, model: assets/lowpoly_guy.glb, area: [30, 30], seed: 1}
entities:
  - name: camera
    camera: {target: [0, 0.5, 0], distance: 26, yaw: 0.6, pitch: 0.55}
