# Small utilities shared by every layer: the error types and the text of an error message.
digitus_add_library(common INTERFACE)
target_compile_features(digitus_common INTERFACE cxx_std_17)
