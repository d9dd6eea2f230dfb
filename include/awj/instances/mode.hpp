// awj/instances/mode.hpp: how the instance lists of awj/instances/ expand.
//
// The library is header-only: every program compiles the solver configurations it uses. A
// program made of many translation units that use the same configurations compiles each of them
// once per unit. The lists in this folder name the configurations the project's own tests and
// examples use most; a build can compile them once instead:
// - one translation unit defines AWJ_DEFINE_INSTANCES and includes the lists (explicit
//   instantiation definitions: `template class ...`);
// - every other unit defines AWJ_EXTERN_INSTANCES (explicit instantiation declarations:
//   `extern template class ...`); the module headers <awj/dem.hpp>, <awj/sph.hpp> and
//   <awj/fem.hpp> then include their list, so a unit that includes a module header uses the
//   compiled configurations instead of generating them again.
// Without either macro the lists expand to nothing and the library stays header-only. The CMake
// target `awj_instances` (CMakeLists.txt) is such a build for the project's own tests and examples;
// docs/getting-started.md shows the same for a user's project and its own configurations.
#pragma once

#if defined(AWJ_DEFINE_INSTANCES) && defined(AWJ_EXTERN_INSTANCES)
#error "awj/instances: define AWJ_DEFINE_INSTANCES (one unit) or AWJ_EXTERN_INSTANCES (the others), not both"
#endif

#if defined(AWJ_DEFINE_INSTANCES)
#define AWJ_INSTANCE template
#elif defined(AWJ_EXTERN_INSTANCES)
#define AWJ_INSTANCE extern template
#endif
