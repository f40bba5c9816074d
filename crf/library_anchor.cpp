namespace explica::crf { int crf_library_anchor = 0; }
