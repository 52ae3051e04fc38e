// macro schinc
