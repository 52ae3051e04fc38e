// macro readrig
