xof 0303txt 0032
// A small skinned strip for the fuzz tests (tests/test_fuzz_loaders.py): two bones, a
// quad pair bent at the middle, normals, texture coordinates, two materials, skin
// weights, and one AnimationSet with rotation, scale, position and matrix keys.
AnimTicksPerSecond { 24; }
Material Red { 1.0; 0.0; 0.0; 1.0;; 10.0; 1.0; 1.0; 1.0;; 0.0; 0.0; 0.0;; }
Frame Root {
 FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
 Frame Upper {
  FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;; }
  Frame Lower {
   FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;; }
  }
 }
 Mesh Strip {
  6;
  -0.5;1.0;0.0;, 0.5;1.0;0.0;, -0.5;2.0;0.0;, 0.5;2.0;0.0;, -0.5;3.0;0.0;, 0.5;3.0;0.0;;
  4;
  3;0,2,1;, 3;1,2,3;, 3;2,4,3;, 3;3,4,5;;
  MeshNormals {
   1;
   0.0;0.0;-1.0;;
   4;
   3;0,0,0;, 3;0,0,0;, 3;0,0,0;, 3;0,0,0;;
  }
  MeshTextureCoords {
   6;
   0.0;1.0;, 1.0;1.0;, 0.0;0.5;, 1.0;0.5;, 0.0;0.0;, 1.0;0.0;;
  }
  MeshMaterialList {
   2;
   4;
   0,0,1,1;;
   { Red }
   Material Blue { 0.0; 0.0; 1.0; 1.0;; 5.0; 0.5; 0.5; 0.5;; 0.0; 0.0; 0.0;; }
  }
  XSkinMeshHeader { 2; 2; 2; }
  SkinWeights {
   "Upper";
   4;
   0, 1, 2, 3;
   1.0, 1.0, 0.5, 0.5;
   1,0,0,0, 0,1,0,0, 0,0,1,0, 0,-1,0,1;;
  }
  SkinWeights {
   "Lower";
   4;
   2, 3, 4, 5;
   0.5, 0.5, 1.0, 1.0;
   1,0,0,0, 0,1,0,0, 0,0,1,0, 0,-2,0,1;;
  }
 }
}
AnimationSet Bend {
 Animation { { Lower }
  AnimationKey { 0; 3; 0;4;1.0,0.0,0.0,0.0;;, 12;4;0.9238795,0.0,0.0,0.3826834;;, 24;4;1.0,0.0,0.0,0.0;;; }
  AnimationKey { 1; 2; 0;3;1.0,1.0,1.0;;, 24;3;1.0,1.5,1.0;;; }
  AnimationKey { 2; 2; 0;3;0.0,1.0,0.0;;, 24;3;0.0,1.2,0.0;;; }
 }
 Animation { { Upper }
  AnimationKey { 4; 2; 0;16;1,0,0,0,0,1,0,0,0,0,1,0,0,1,0,1;;, 24;16;0,0,-1,0,0,1,0,0,1,0,0,0,0,1,0,1;;; }
 }
}
