# Project-wide warning flags and reproducible floating point.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow
                    -Wno-missing-field-initializers
                    -ffp-contract=off -Wno-psabi)
if(QOCSIM_WERROR)
  add_compile_options(-Werror)
endif()
