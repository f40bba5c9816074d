namespace explica::stages { int stages_library_anchor = 0; }
