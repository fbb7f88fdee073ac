# Project-wide warning flags and reproducible floating point.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow
                    -Wno-missing-field-initializers
                    # GCC 12 reports impossible std::string overlaps (GCC bug 105329).
                    -Wno-restrict
                    -ffp-contract=off -Wno-psabi)
if(QOCSIM_WERROR)
  add_compile_options(-Werror)
endif()
