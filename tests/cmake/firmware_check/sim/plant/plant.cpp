int plant() { return 1; }
