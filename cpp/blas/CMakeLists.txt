# The controllers' BLAS and LAPACK: the reference ones (Debian's libblas3 and
# liblapack3), in place of the casadi wheel's OpenBLAS.
#
# libipopt and libcoinmumps need libcasadi-tp-openblas.so.0 by that name. OpenBLAS
# writes into every page of its 256 MiB buffer as it loads, which made each
# controller about 140 MB resident before its first solve. The OCPs' linear
# algebra is block_ldl's own; Ipopt's vector operations and the MUMPS fallback
# call BLAS on vectors of a few hundred entries, where the reference routines
# are as fast (the bench measures it).
#
# How it stands in: this library has that soname and needs the reference BLAS
# and LAPACK. Every program linked with landing_ocp needs it before libipopt,
# with its folder first on the program's run path, so the dynamic linker loads
# it first; libipopt's need of the same soname is then met by it, and their BLAS
# symbols resolve to the reference libraries.
find_library(LANDING_REFERENCE_BLAS NAMES libblas.so.3 blas)
find_library(LANDING_REFERENCE_LAPACK NAMES liblapack.so.3 lapack)
if(NOT LANDING_REFERENCE_BLAS OR NOT LANDING_REFERENCE_LAPACK)
  message(FATAL_ERROR "the reference BLAS and LAPACK (Debian libblas3, liblapack3) are missing: run `make system`")
endif()

set(LANDING_BLAS_DIR "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
add_library(landing_reference_blas SHARED reference_blas.c)
set_target_properties(landing_reference_blas PROPERTIES
  OUTPUT_NAME casadi-tp-openblas
  SOVERSION 0
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(landing_reference_blas PRIVATE
  "-Wl,--no-as-needed" "${LANDING_REFERENCE_LAPACK}" "${LANDING_REFERENCE_BLAS}")
