"""Vectors, quaternions and quaternion-vector transforms over numpy arrays, batched on
leading axes. Quaternions are [x, y, z, w] (the glTF order) everywhere in the engine."""
