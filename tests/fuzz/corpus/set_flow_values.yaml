a: {b: 1}
#set a.b=[1, [2
#set a.c={x: 1}
#set a.d=&x [*x]
