"""Texture images through Pillow: PNG, JPEG and 32-bit uncompressed TGA (the seed's,
stored bottom to top; Pillow reads its origin flag), as (H, W, 4) uint8, top row first."""

from __future__ import annotations

import io

import numpy as np

from engine.errors import EngineError


def decode_image(blob: bytes, where: str) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(blob)) as img:
            return np.asarray(img.convert("RGBA"), dtype=np.uint8).copy()
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise EngineError(f"cannot decode image: {exc}", where) from None
