

import engine  # noqa: F401,E402  (first: single-threaded BLAS before numpy loads, as under `engine`)
