// Forced into every SDK source of the firmware build (-include), which compiles with
// -fno-exceptions: the SDK's C boundary wraps its bodies in try { } catch (...) { } so that
// no C++ exception crosses into C. Without exceptions nothing can be thrown, the handlers
// are dead code, and GCC refuses the keywords; these turn them into the equivalent
// if (true) { body } else if (false) { handler }, as libstdc++'s own __try/__catch do.
// A stopgap: the better fix is UT_TRY / UT_CATCH_ALL macros in the SDK itself
// (docs/firmware.md, "What is left").
#pragma once
#if !defined(__cpp_exceptions)
#define try if (true)
#define catch(...) else if (false)
#endif
