a: {b: 1}
#set a..b=1
#set =1
#set a[x]=1
#set a.b
