# Warning flags for kinoplan's own targets (never propagated to consumers).
add_library(kinoplan_warnings INTERFACE)
target_compile_options(kinoplan_warnings INTERFACE -Wall -Wextra -Wpedantic)
