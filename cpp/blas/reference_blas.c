/* Nothing is defined here on purpose: this library exists for its name and its
 * dependencies. It is called libcasadi-tp-openblas.so.0, the BLAS libipopt and
 * MUMPS ask for, and needs the reference BLAS and LAPACK; loaded first by the
 * controllers, it stands in for the wheel's OpenBLAS, whose constructor maps a
 * 256 MiB buffer and writes every page of it (about 130 MB resident per
 * process). See cpp/blas/CMakeLists.txt and docs/notes/speed.md. */
