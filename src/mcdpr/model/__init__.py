"""The robot description: the immutable `Robot` value (`robot`) and its file format (`file`)."""
