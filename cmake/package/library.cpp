// libforsense3d.so is every layer's static library linked in whole (cmake/install.cmake); a
// shared library needs a source of its own, and this is it.
