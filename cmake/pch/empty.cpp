// The one source of lnt_test_pch, the target that holds the plain tests' precompiled header.
