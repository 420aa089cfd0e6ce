a: "abc
