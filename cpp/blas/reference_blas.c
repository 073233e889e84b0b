/* Nothing is defined here on purpose: this library exists for its name and its
 * dependencies. It is called libcasadi-tp-openblas.so.0, the BLAS libipopt and
 * MUMPS ask for, and needs the reference BLAS and LAPACK; loaded first by the
 * controllers, it stands in for the wheel's OpenBLAS, whose constructor writes
 * every page of a 256 MiB buffer. cpp/blas/CMakeLists.txt says how and why. */
