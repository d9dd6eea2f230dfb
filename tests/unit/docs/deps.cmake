# The docs tests read docs/*.md and examples/ from the source tree.
target_compile_definitions(test_docs PRIVATE AWJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The docs area compiles at AWJ_TEST_OPTIMIZATION (-O1) like every test area (tests/CMakeLists.txt).
