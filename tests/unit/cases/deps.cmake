# The scenes of the sanitizer-only file read the committed recording of examples/whole_stage.
target_compile_definitions(test_cases PRIVATE AWJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
