<histogram>
  <bin low="1ms">10</bin>
  <bin low="2000us">30</bin>
  <bin low="0.004s">0</bin>
</histogram>
