a: {b: 1}
#set a.b=- 1
#set a.c=x: 1
