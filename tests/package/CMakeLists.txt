# An outside project finds the installed SDK with find_package(UrbanTrench) and links
# UrbanTrench::sdk: install this build into a scratch prefix, configure, build and run it.
add_test(NAME package.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DSANITIZE=${UT_SANITIZE}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600)
