twip_add_layer(sim DEPS twip::control twip::estimation)
# GCC notes that 64-byte vectors change the calling convention between AVX-512 and other code;
# batch.cpp's kernels inline all they call (flatten) but libm's scalar sincos, so no vector
# crosses such a boundary.
set_source_files_properties(batch.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
