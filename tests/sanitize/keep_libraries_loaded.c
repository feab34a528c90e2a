/* scripts/test.sh --sanitize preloads this into every process of the suite: dlclose does
 * nothing. Libraries that a process loads and unloads (Mesa's OpenGL driver under VTK, rosbag's
 * compression plugins, OpenCV's video plugins) keep their globals mapped until the process
 * ends, so LeakSanitizer still sees the memory those globals hold as reachable, instead of
 * reporting it as leaked from an "unknown module" that no suppression could name. */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}
