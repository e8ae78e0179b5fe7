int node() { return 2; }
