// Compile-cost consumer TU: rod_shell_scene.cpp with the model's default connection kinds (every
// kind a rod + shell mesh can produce, connection_kinds_for<Parts>) instead of the scene's one kind.
#define ANYDIM_CC_ALL_KINDS 1
#include "rod_shell_scene.cpp"
