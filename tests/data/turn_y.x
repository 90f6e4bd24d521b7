xof 0303txt 0032
// A known rotation key: Root turns 90 degrees about the file's +Y over one second, written
// once as rotation keys (type 0) and once as matrix keys (type 4). The frame "Turned" holds
// the same turn as its FrameTransformMatrix (D3DXMatrixRotationY(pi/2), row vectors), so
// its rest pose is what the clips end in. Arm sits 1 m along the file's +X from Root.
AnimTicksPerSecond { 10; }
Frame Root {
 FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
 Frame Arm {
  FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1;; }
 }
}
Frame Turned {
 FrameTransformMatrix { 0,0,-1,0, 0,1,0,0, 1,0,0,0, 0,0,0,1;; }
 Frame TurnedArm {
  FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1;; }
 }
}
AnimationSet TurnKeys {
 Animation { { Root }
  AnimationKey { 0; 2; 0;4;1.0,0.0,0.0,0.0;;, 10;4;0.70710678118654752,0.0,-0.70710678118654752,0.0;;; }
 }
}
AnimationSet TurnMatrix {
 Animation { { Root }
  AnimationKey { 4; 2; 0;16;1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1;;, 10;16;0,0,-1,0,0,1,0,0,1,0,0,0,0,0,0,1;;; }
 }
}
