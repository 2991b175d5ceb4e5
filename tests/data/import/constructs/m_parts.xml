<!-- Included by m_basic.xml: BSDFs with ids, used there through <ref>. -->
<scene version="3.0.0">
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="$grey"/>
    </bsdf>
    <bsdf type="twosided" id="red">
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.1, 0.1"/></bsdf>
    </bsdf>
</scene>
