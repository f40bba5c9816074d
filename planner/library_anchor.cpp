// Placeholder so the library has a translation unit until the planner lands.
namespace explica::planner { int planner_library_anchor = 0; }
