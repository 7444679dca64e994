/* liburbantrench.so is the static archive linked whole (sdk/CMakeLists.txt); a shared
 * library target needs one source of its own, and this is it. Nothing here is exported. */
typedef int ut_shared_library_has_no_code_of_its_own;
